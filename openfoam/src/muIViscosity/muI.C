/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "muI.H"
#include "addToRunTimeSelectionTable.H"
#include "surfaceFields.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{
    defineTypeNameAndDebug(muI, 0);

    addToRunTimeSelectionTable
    (
        viscosityModel,
        muI,
        dictionary
    );
}
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::viscosityModels::muI::readCoeffs()
{
    etaMax_ = dimensionedScalar("eta_max", dimDynamicViscosity, muICoeffs_);
    etaMin_ = dimensionedScalar
    (
        "eta_min", dimDynamicViscosity, muICoeffs_.getOrDefault<scalar>("eta_min", 0)
    );
    gammaDotMin_ = dimensionedScalar
    (
        "gammaDotMin", dimless/dimTime,
        muICoeffs_.getOrDefault<scalar>("gammaDotMin", 1e-8)
    );
    rho_ = dimensionedScalar
    (
        "rho", dimDensity,
        muICoeffs_.found("rho") ? muICoeffs_ : viscosityProperties_
    );
    pName_ = muICoeffs_.getOrDefault<word>("p", "p");

    if
    (
        etaMax_.value() <= 0 || etaMin_.value() < 0
     || etaMin_.value() > etaMax_.value()
     || gammaDotMin_.value() <= 0 || rho_.value() <= 0
    )
    {
        FatalIOErrorInFunction(muICoeffs_)
            << "muI needs 0 <= eta_min <= eta_max, eta_max > 0,"
            << " gammaDotMin > 0 and rho > 0; got eta_min " << etaMin_.value()
            << ", eta_max " << etaMax_.value()
            << ", gammaDotMin " << gammaDotMin_.value()
            << ", rho " << rho_.value() << exit(FatalIOError);
    }
}


const Foam::volScalarField* Foam::viscosityModels::muI::pressure() const
{
    return U_.db().findObject<volScalarField>(pName_);
}


Foam::tmp<Foam::volScalarField> Foam::viscosityModels::muI::eta
(
    const volScalarField& gammaDot,
    const volScalarField& pPlus
)
{
    return law_.mu(gammaDot, pPlus)*pPlus/gammaDot;
}


Foam::tmp<Foam::volScalarField>
Foam::viscosityModels::muI::calcNu()
{
    const volScalarField* pPtr = pressure();

    if (!pPtr)
    {
        // Before the solver has made p: the material is taken to be at rest
        return volScalarField::New
        (
            name_ + "AtRest",
            U_.mesh(),
            etaMax_/rho_
        );
    }

    const volScalarField pPlus
    (
        max(*pPtr, dimensionedScalar(dimPressure, Zero))
    );
    const volScalarField gammaDot(max(strainRate(), gammaDotMin_));

    return max(min(eta(gammaDot, pPlus), etaMax_), etaMin_)/rho_;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::viscosityModels::muI::muI
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi,
    const word& coeffsName
)
:
    viscosityModel(name, viscosityProperties, U, phi),
    muICoeffs_(viscosityProperties.optionalSubDict(coeffsName)),
    law_(muICoeffs_),
    // their dimensions; readCoeffs() sets their values, with the defaults
    etaMax_("eta_max", dimDynamicViscosity, Zero),
    etaMin_("eta_min", dimDynamicViscosity, Zero),
    gammaDotMin_("gammaDotMin", dimless/dimTime, Zero),
    rho_("rho", dimDensity, Zero),
    pName_(),
    nu_
    (
        IOobject
        (
            name,
            U_.time().timeName(),
            U_.db(),
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        ),
        U_.mesh(),
        dimensionedScalar(dimViscosity, Zero)
    ),
    UEvent_(-1),
    pEvent_(-1)
{
    readCoeffs();
    nu_ = calcNu();
}


Foam::viscosityModels::muI::muI
(
    const word& name,
    const dictionary& viscosityProperties,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    muI(name, viscosityProperties, U, phi, typeName + "Coeffs")
{}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::viscosityModels::muI::correct()
{
    const volScalarField* pPtr = pressure();

    if (pPtr && U_.eventNo() == UEvent_ && pPtr->eventNo() == pEvent_)
    {
        return;
    }

    nu_ = calcNu();

    if (pPtr)
    {
        UEvent_ = U_.eventNo();
        pEvent_ = pPtr->eventNo();
    }
}


bool Foam::viscosityModels::muI::read
(
    const dictionary& viscosityProperties
)
{
    viscosityModel::read(viscosityProperties);

    muICoeffs_ = viscosityProperties.optionalSubDict(type() + "Coeffs");
    law_.read(muICoeffs_);
    readCoeffs();
    UEvent_ = -1;

    return true;
}


// ************************************************************************* //
